# Copyright 2026 dh_robot_sim contributors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""dh_robot_sim: any serial robot from a D-H table, as a ROS 2 node; this is the pure core."""

from .presets import load_preset, PRESETS
from .robot import Robot

__all__ = ['load_preset', 'PRESETS', 'Robot']

"""/tf and /tf_static from dh_sim_node, held to the URDF it publishes (yourdfpy the oracle)."""

import io

from dh_robot_sim import load_preset
from dh_robot_sim.kinematics import quaternion_to_matrix, translation
from dh_robot_sim.ros.qos import LATCHED
import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from ros_harness import Probe
from test_interfaces import distro, TYPE_HASHES
from tf2_msgs.msg import TFMessage
import yourdfpy

pytestmark = pytest.mark.ros


# tf2's static listener: one sample kept per writer would not do, as a keyless topic keeps
# depth samples of all writers together, and two robots write /tf_static.
STATIC_LISTENER = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)


class TfListener:
    """What a tf2 listener hears: each child frame's last transform, and /tf by its stamp."""

    def __init__(self, node):
        self.static, self.dynamic, self.by_stamp = {}, {}, {}
        node.create_subscription(TFMessage, '/tf', self._on_dynamic, 100)
        node.create_subscription(TFMessage, '/tf_static', self._on_static, STATIC_LISTENER)

    def _on_dynamic(self, message):
        for transform in message.transforms:
            self.dynamic[transform.child_frame_id] = transform
        stamp = message.transforms[0].header.stamp
        self.by_stamp[(stamp.sec, stamp.nanosec)] = message

    def _on_static(self, message):
        for transform in message.transforms:
            self.static[transform.child_frame_id] = transform

    def frames(self):
        """Return every child frame heard of."""
        return set(self.static) | set(self.dynamic)

    def chain(self, frame, root, dynamic=None):
        """Return root <- frame (4x4), composed from /tf_static and ``dynamic`` (or /tf)."""
        transforms = {**self.static, **(self.dynamic if dynamic is None else dynamic)}
        pose = np.eye(4)
        while frame != root:
            transform = transforms[frame]
            pose = matrix(transform.transform) @ pose
            frame = transform.header.frame_id
        return pose


def matrix(transform):
    """Return the 4x4 of a geometry_msgs/Transform."""
    rotation, translation = transform.rotation, transform.translation
    pose = np.eye(4)
    pose[:3, :3] = quaternion_to_matrix([rotation.x, rotation.y, rotation.z, rotation.w])
    pose[:3, 3] = [translation.x, translation.y, translation.z]
    return pose


def settled_tf(probe, listener, q, listening=None):
    """
    Command q through ``probe``; return the /tf stamped as the joint_states that reached it.

    ``listening``: the probe whose node holds ``listener``, when it is another.
    """
    state = probe.command_and_wait([], q)
    stamp = (state.header.stamp.sec, state.header.stamp.nanosec)
    assert (listening or probe).spin_until(lambda: stamp in listener.by_stamp)
    return {transform.child_frame_id: transform
            for transform in listener.by_stamp[stamp].transforms}


@pytest.mark.parametrize('preset', ['puma560', 'puma560_modified', 'stanford', 'scara'])
def test_the_tf_tree_is_the_urdf_at_the_published_joint_states(sim, preset):
    node, probe = sim(preset=preset, base_xyz=[0.1, -0.2, 0.3], tool_xyz=[0.0, 0.0, 0.05],
                      tool_rpy=[0.0, 0.3, 0.0])
    listener = TfListener(probe.node)
    assert probe.spin_until(lambda: probe.descriptions and listener.static)
    urdf = yourdfpy.URDF.load(io.StringIO(probe.descriptions[-1].data),
                              build_scene_graph=True, load_meshes=False)
    links = {link.name for link in urdf.robot.links} - {'world'}
    moving = {joint.child for joint in urdf.robot.joints if joint.type != 'fixed'}
    rng = np.random.default_rng(21)
    for _ in range(4):
        q = node.robot.random(rng)
        dynamic = settled_tf(probe, listener, q)
        assert set(dynamic) == moving and listener.frames() == links
        urdf.update_cfg(dict(zip(node.robot.joint_names, q)))
        for link in links:
            np.testing.assert_allclose(listener.chain(link, 'world', dynamic),
                                       urdf.get_transform(link, 'world'), atol=1e-9,
                                       err_msg=link)
        np.testing.assert_allclose(listener.chain('tool', 'world', dynamic), node.robot.fk(q),
                                   atol=1e-9)


def test_tf_carries_the_distros_tfmessage_and_static_transforms_are_latched(sim):
    node, probe = sim(preset='puma560')
    infos = probe.node.get_publishers_info_by_topic('/tf')
    assert [info.node_name for info in infos] == ['dh_sim_node']
    assert str(infos[0].topic_type_hash) == TYPE_HASHES[distro()]['tf2_msgs/msg/TFMessage']
    static = probe.node.get_publishers_info_by_topic('/tf_static')[0].qos_profile
    assert static.durability == LATCHED.durability  # (discovery does not carry the depth)
    late = TfListener(probe.node)  # joins after the static transforms went out
    assert probe.spin_until(lambda: {'link0', 'tool'} <= set(late.static))


def test_two_robot_processes_with_prefixes_share_one_tree_and_no_frame_name(
        simulators, context):
    arms = {name: simulators('-r', f'__ns:=/{name}', '-p', f'preset:={preset}',
                             '-p', f'frame_prefix:={name}/', '-p', f'base_xyz:=[{x},0.0,0.0]')
            for name, preset, x in (('arm1', 'puma560', 0.0), ('arm2', 'scara', 1.5))}
    probes = {name: Probe(context, f'/{name}') for name in arms}
    listener = TfListener(probes['arm1'].node)
    try:
        dynamic = {}
        for name, preset, seed, x in (('arm1', 'puma560', 1, 0.0), ('arm2', 'scara', 2, 1.5)):
            probes[name].wait_for_subscriber(timeout=20.0)
            robot = load_preset(preset)
            q = robot.random(np.random.default_rng(seed))
            dynamic.update(settled_tf(probes[name], listener, q, listening=probes['arm1']))
            assert probes['arm1'].spin_until(lambda: f'{name}/link0' in listener.static)
            np.testing.assert_allclose(listener.chain(f'{name}/tool', 'world', dynamic),
                                       translation(x, 0.0, 0.0) @ robot.fk(q), atol=1e-9)
        frames = listener.frames()
        first = {frame for frame in frames if frame.startswith('arm1/')}
        second = {frame for frame in frames if frame.startswith('arm2/')}
        assert first and second and first | second == frames  # world is the parent only
        roots = {transform.header.frame_id for transform in listener.static.values()
                 if not transform.header.frame_id.startswith(('arm1/', 'arm2/'))}
        assert roots == {'world'}
    finally:
        for probe in probes.values():
            probe.close()
    for arm in arms.values():
        assert arm.stop()[0] == 0


def test_publish_tf_false_leaves_tf_to_robot_state_publisher(sim):
    node, probe = sim(preset='puma560', publish_tf=False)
    assert probe.spin_until(lambda: probe.descriptions)
    assert probe.node.count_publishers('/tf') == 0
    assert probe.node.count_publishers('/tf_static') == 0


def test_the_urdf_gives_moveit_each_joints_speed_limit(sim):
    node, probe = sim(preset='puma560', max_joint_velocity=[0.5, 0.5, 0.5, 1.0, 1.0, 0.0])
    assert probe.spin_until(lambda: probe.descriptions)

    def velocities():
        urdf = yourdfpy.URDF.load(io.StringIO(probe.descriptions[-1].data), load_meshes=False)
        return [joint.limit.velocity for joint in urdf.robot.joints if joint.type != 'fixed']
    assert velocities() == [0.5, 0.5, 0.5, 1.0, 1.0, 1.0]  # 0 = no limit: the default 1.0
    assert probe.set_parameters(max_joint_velocity=2.0)[0].successful
    assert probe.spin_until(lambda: velocities() == [2.0] * 6)

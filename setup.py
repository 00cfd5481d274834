"""Setup for the dh_robot_sim ament_python package."""

from glob import glob
import os

from setuptools import find_packages, setup

package_name = 'dh_robot_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'bench']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml', 'README.md']),
        (os.path.join('share', package_name, 'config'),
         glob('config/*.yaml') + glob('config/*.rviz')),
        (os.path.join('share', package_name, 'config', 'robots'), glob('config/robots/*.yaml')),
        (os.path.join('share', package_name, 'launch'), glob('launch/*.launch.py')),
    ],
    install_requires=['setuptools', 'numpy', 'PyYAML'],
    zip_safe=True,
    maintainer='dh_robot_sim maintainers',
    maintainer_email='dh-robot-sim@example.com',
    description='A generic D-H robot simulator node for ROS 2.',
    license='Apache-2.0',
    extras_require={
        'test': ['pytest', 'hypothesis', 'yourdfpy', 'matplotlib', 'scipy', 'playwright'],
        'snapshot': ['matplotlib'],
        'panel': ['viser'],
    },
    tests_require=['pytest', 'hypothesis', 'yourdfpy', 'matplotlib', 'scipy'],
    # Each program is scripts/dh_sim_launcher under its own name (symbolic links), installed
    # to lib/dh_robot_sim where ros2 run finds it; it needs no sourced environment.
    scripts=[os.path.join('scripts', name) for name in (
        'dh_sim_node', 'dh_sim_panel', 'dh_sim_run', 'dh_sim_fk', 'dh_sim_snapshot')],
)

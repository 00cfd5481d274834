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
    entry_points={
        'console_scripts': [
            'dh_sim_node = dh_robot_sim.ros.node:main',
            'dh_sim_panel = dh_robot_sim.panel.main:main',
            'dh_sim_run = dh_robot_sim.run:main',
            'dh_sim_fk = dh_robot_sim.cli:main',
            'dh_sim_snapshot = dh_robot_sim.snapshot:main',
        ],
    },
)

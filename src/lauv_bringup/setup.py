import os

from setuptools import find_packages, setup

PACKAGE = 'lauv_bringup'


def config_data_files():
    """(share dir, [files]) pairs for every file under the workspace's config/."""
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.normpath(os.path.join(here, '..', '..', 'config'))
    if not os.path.isdir(root):  # building from an sdist: config was copied in
        root = os.path.join(here, 'config')
    out = []
    for dirpath, _, files in os.walk(root):
        rel = os.path.relpath(dirpath, root)
        dest = os.path.normpath(os.path.join('share', PACKAGE, 'config', rel))
        paths = [os.path.relpath(os.path.join(dirpath, f), here) for f in sorted(files)]
        if paths:
            out.append((dest, paths))
    return out

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('lib/' + PACKAGE, ['launchers/lauv', 'launchers/lauv_recorder', 'launchers/lauv_replay',
                           'launchers/lauv_foxglove']),
        ('share/' + PACKAGE + '/launch', ['launch/lauv.launch.py']),
        # config/ lives at the workspace root (one YAML per node, the vehicle, the scenarios);
        # it is shipped as share/lauv_bringup/config so an installed `lauv` finds it.
        *config_data_files(),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='LAUV GNC developers',
    maintainer_email='lauv-gnc@example.org',
    description='The lauv command: scenarios, node graph runner, MCAP recorder, replay, report and benchmarks',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'lauv = lauv_bringup.cli:main',
            'lauv_recorder = lauv_bringup.recorder:main',
            'lauv_replay = lauv_bringup.replay:main',
            'lauv_foxglove = lauv_bringup.foxglove_bridge:main'
        ],
    },
)

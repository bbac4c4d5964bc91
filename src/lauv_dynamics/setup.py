from setuptools import find_packages, setup

PACKAGE = 'lauv_dynamics'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('lib/' + PACKAGE, ['launchers/lauv_simulator', 'launchers/lauv_sensors']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='LAUV GNC developers',
    maintainer_email='lauv-gnc@example.org',
    description='6-DOF LAUV dynamics simulator (Fossen 2021), actuators, ocean current and sensor models',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'lauv_simulator = lauv_dynamics.nodes.simulator:main',
            'lauv_sensors = lauv_dynamics.nodes.sensors:main'
        ],
    },
)

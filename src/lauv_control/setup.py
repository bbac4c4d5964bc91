from setuptools import find_packages, setup

PACKAGE = 'lauv_control'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('lib/' + PACKAGE, ['launchers/lauv_heading_controller', 'launchers/lauv_pitch_controller', 'launchers/lauv_speed_controller']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='LAUV GNC developers',
    maintainer_email='lauv-gnc@example.org',
    description='SMC, MSS, DSC and PID heading and pitch/depth control and speed control for the LAUV',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'lauv_heading_controller = lauv_control.nodes.heading:main',
            'lauv_pitch_controller = lauv_control.nodes.pitch:main',
            'lauv_speed_controller = lauv_control.nodes.speed:main'
        ],
    },
)

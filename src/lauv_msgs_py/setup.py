from setuptools import find_packages, setup

PACKAGE = 'lauv_msgs_py'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='LAUV GNC developers',
    maintainer_email='lauv-gnc@example.org',
    description='Topic names, QoS, REP-103/105 frame conversion and message converters for the LAUV GNC stack',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            
        ],
    },
)

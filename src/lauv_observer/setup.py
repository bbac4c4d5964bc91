from setuptools import find_packages, setup

PACKAGE = 'lauv_observer'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('lib/' + PACKAGE, ['launchers/lauv_observer']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='LAUV GNC developers',
    maintainer_email='lauv-gnc@example.org',
    description='Sliding-mode observer and GPS / dead-reckoning navigation for the LAUV',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'lauv_observer = lauv_observer.nodes.observer:main'
        ],
    },
)

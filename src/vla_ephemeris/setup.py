"""Install vla_ephemeris as an ament_python package (executables in lib/<package>)."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'vla_ephemeris'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.py')),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='VLA pointing developers',
    maintainer_email='vla-pointing@example.org',
    description=open('package.xml').read().split('<description>')[1].split('</description>')[0],
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ephemeris = vla_ephemeris.console:ephemeris',
            'array_controller = vla_ephemeris.console:array_controller',
        ],
    },
)

"""Install vla_bringup as an ament_python package (executables in lib/<package>)."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'vla_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.py')),
        ('share/' + package_name + '/config',
         glob('config/*.yaml') + glob('config/*.json') + glob('config/*.xml')),
        ('share/' + package_name + '/scenarios', glob('scenarios/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='VLA pointing developers',
    maintainer_email='vla-pointing@example.org',
    description=open('package.xml').read().split('<description>')[1].split('</description>')[0],
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'runner = vla_bringup.runner:main',
            'recorder = vla_bringup.console:recorder',
            'foxglove_bridge = vla_bringup.console:foxglove_bridge',
            'report = vla_bringup.report:main',
            'studies = vla_bringup.studies:main',
            'demo = vla_bringup.demo:main',
            'scenario = vla_bringup.scenario:main',
            'antenna_container = vla_bringup.console:antenna_container',
        ],
    },
)

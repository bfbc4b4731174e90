"""The workspace builds every package so that `ros2 run <pkg> <exe>` finds it."""

from pathlib import Path

import pytest

TOP = Path(__file__).resolve().parents[1]
EXECUTABLES = {
    'vla_ephemeris': ['ephemeris'],
    'vla_servo': ['axis_servo', 'supervisor'],
    'vla_plant': ['plant'],
    'vla_gree': ['gree'],
    'vla_bringup': ['runner', 'recorder', 'report', 'studies', 'demo'],
}


@pytest.mark.parametrize('package', sorted(EXECUTABLES))
def test_package_installed_for_ros2_run(package):
    prefix = TOP / 'install' / package
    assert (prefix / 'share' / package / 'package.xml').is_file()
    marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / package
    assert marker.is_file()
    for exe in EXECUTABLES[package]:
        assert (prefix / 'lib' / package / exe).is_file(), f'{package}/{exe} not installed'


def test_package_xml_has_valid_maintainer():
    import xml.etree.ElementTree as ET
    for pkg_xml in (TOP / 'src').glob('*/package.xml'):
        root = ET.parse(pkg_xml).getroot()
        maintainer = root.find('maintainer')
        assert maintainer is not None and '@' in maintainer.get('email', ''), pkg_xml
        assert root.find('name').text == pkg_xml.parent.name


def test_interfaces_import_with_constants():
    from vla_interfaces.msg import AxisStatus, Source
    from vla_interfaces.srv import SetMode
    assert Source.FRAME_RADEC_J2000 == 1
    assert AxisStatus.MODE_REMOTE_POSITION == 6
    assert SetMode.Request.AXIS_BOTH == 2

"""/diagnostics names and levels (issue 11): every mode against every interlock, and two
antennas kept apart on the global topic."""

import pytest

from vla_servo import modes as md
from vla_servo.diagnostics import (LEVEL_ERROR, LEVEL_OK, LEVEL_WARN, diagnostic_hardware_id,
                                   diagnostic_level)

SAFE = {md.INTERLOCK_STOW, md.INTERLOCK_EMERGENCY_OFF}


@pytest.mark.parametrize('mode', sorted(md.MODE_NAMES))
@pytest.mark.parametrize('bit', [0] + sorted(md.INTERLOCK_NAMES))
def test_the_level_matches_the_mode_and_the_interlock(mode, bit):
    level = diagnostic_level(mode, bit)
    if bit and bit not in SAFE:
        assert level == LEVEL_ERROR          # a fault is an error in any mode
    elif bit == md.INTERLOCK_EMERGENCY_OFF or mode == md.MODE_EMERGENCY_OFF:
        assert level == LEVEL_WARN           # a chosen safe state, held until reset
    else:
        assert level == LEVEL_OK             # a stowed antenna is not an error
    # a fault beside the stow pin is still an error
    assert diagnostic_level(mode, md.INTERLOCK_STOW | md.INTERLOCK_OVERSPEED) == LEVEL_ERROR


def test_two_antennas_are_told_apart():
    assert diagnostic_hardware_id('/ea01', 'az') == 'ea01/az_drive'
    assert diagnostic_hardware_id('/ea02', 'az') == 'ea02/az_drive'
    assert diagnostic_hardware_id('/', 'el') == 'el_drive'

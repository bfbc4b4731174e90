"""A source request: the fields of vla_interfaces/Source in SI units and radians."""

from dataclasses import dataclass

FRAME_HADEC = 0          # Source.FRAME_HADEC
FRAME_RADEC_J2000 = 1    # Source.FRAME_RADEC_J2000
FRAME_AZEL = 2           # Source.FRAME_AZEL
FRAMES = {FRAME_HADEC: 'HADEC', FRAME_RADEC_J2000: 'RADEC_J2000', FRAME_AZEL: 'AZEL'}


@dataclass(frozen=True)
class SourceSpec:
    """A source request (fields as vla_interfaces/Source; SI, radians)."""

    name: str = ''
    frame: int = FRAME_HADEC
    ha_rad: float = 0.0        # [rad] hour angle at epoch_unix_s, positive west (HADEC)
    ra_rad: float = 0.0        # [rad] ICRS right ascension (RADEC_J2000)
    dec_rad: float = 0.0       # [rad] declination (HADEC, RADEC_J2000)
    az_rad: float = 0.0        # [rad] sky azimuth, north 0 east +pi/2 (AZEL)
    el_rad: float = 0.0        # [rad] elevation axis angle (AZEL), el > pi/2 = over the top
    epoch_unix_s: float = 0.0  # [s] epoch of ha_rad; 0 = the time of set_source
    duration_s: float = 0.0    # [s] requested track length; 0 = until the source sets

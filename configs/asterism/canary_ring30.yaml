# Three natural guide stars evenly spaced on a 30 arcsec ring, target on axis (paper, sec. 4).
ring:
  count: 3
  radius_arcsec: 30
  angle0_deg: 90        # first star at +y, the others at 210 and 330 deg
target:
  x_arcsec: 0
  y_arcsec: 0

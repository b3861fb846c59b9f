# Shack-Hartmann WFS. `geometric` gives the mean gradient per subaperture (noiseless study);
# `carmen simulate --noise` switches to the diffractive model with photon and read noise.
model: geometric
noise: false
diffractive:
  wavelength_nm: 700        # visible NGS WFS band centre (the paper gives none)
  npix: 20                  # 20x20 pixels per subaperture (paper)
  pixel_scale_arcsec: 0.24  # ~lambda/d: FOV 4.8" holds the seeing spot + open-loop tilt
  upsample: 3               # pupil sampled 3x finer than the screens for the FFT (2.5 cm)
  binning: 2                # FFT image 2x oversampled, binned onto the detector
  photons_per_subap: 100    # paper: 100 photons per subaperture per frame
  read_noise_e: 0.2         # paper: 0.2 e- rms
  threshold_fraction: 0.1   # thresholded CoG: T = 0.1 x brightest pixel

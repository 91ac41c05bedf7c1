"""Random sea of linear (Airy) waves: spectra, Borgman partition, dispersion, kinematics."""

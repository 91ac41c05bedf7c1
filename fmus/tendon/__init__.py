"""The tendon: a tensioned nonlinear finite-difference beam, and a massless spring with the same interface."""

"""wire: the vision and command wire formats (FIRASim, SSL-Vision, grSim); the simulator work fills it."""

"""exoopt: actuator and motion-timing optimisation for lower-limb exoskeletons."""

__version__ = "0.1.0"

"""The world: arena and layouts, light field and sensors, motion, the simulation.

It knows nothing of chromosomes; controllers drive it through
:class:`cga.world.simulation.Simulation`.
"""

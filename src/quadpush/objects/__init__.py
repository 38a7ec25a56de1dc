"""Object families, variant tables, procedural shapes, CoACD prototypes and MJCF bodies."""

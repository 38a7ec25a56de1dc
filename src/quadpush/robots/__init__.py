"""Robot registry, Menagerie loading with walker servos, and primitive collider fitting."""

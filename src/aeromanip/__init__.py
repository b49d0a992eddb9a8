"""aeromanip: trajectory control of multirotor aerial manipulators."""

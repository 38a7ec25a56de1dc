"""The paper outputs: Table III and Figures 3-5."""

"""Figures: time histories (Fig. 3) and vehicle frames (Fig. 2)."""

"""Figures: time histories (Fig. 3), vehicle frames (Fig. 2), and the 3-D replay page in the browser."""

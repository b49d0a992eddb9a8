"""Closed-loop and open-loop simulation as compiled CasADi loops."""

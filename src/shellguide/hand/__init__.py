"""The person's hand: paths in the shell frame or the world, the input kinds (eq. 30)."""

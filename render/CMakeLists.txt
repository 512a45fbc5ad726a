# Drawing from snapshots only; never steps physics.

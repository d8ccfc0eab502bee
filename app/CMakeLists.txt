# The felis executable.

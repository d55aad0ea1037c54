# The built-in human-like operator model (`--pilot operator`). See engine/pilots.h for every
# field; these are its defaults, calibrated as the README describes.
type: operator
speed: 2.0

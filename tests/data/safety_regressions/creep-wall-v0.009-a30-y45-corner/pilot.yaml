type: timeline
commands:
  - {t: 0.0}
  - {t: 1.0, forward: 0.006364, left: -0.006364}

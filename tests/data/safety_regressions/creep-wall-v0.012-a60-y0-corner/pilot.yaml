type: timeline
commands:
  - {t: 0.0}
  - {t: 1.0, forward: 0.012000, left: -0.000000}

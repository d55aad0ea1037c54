type: timeline
commands:
  - {t: 0.0}
  - {t: 1.0, forward: 0.013435, left: -0.013435}

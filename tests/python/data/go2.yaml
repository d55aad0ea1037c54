type: timeline
commands:
  - {t: 0.0}
  - {t: 0.5, forward: 2.0}

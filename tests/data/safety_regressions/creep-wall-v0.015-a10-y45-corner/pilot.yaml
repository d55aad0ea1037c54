type: timeline
commands:
  - {t: 0.0}
  - {t: 1.0, forward: 0.010607, left: -0.010607}

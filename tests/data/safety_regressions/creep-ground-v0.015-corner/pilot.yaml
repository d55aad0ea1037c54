type: timeline
commands:
  - {t: 0.0}
  - {t: 1.0, up: -0.015}

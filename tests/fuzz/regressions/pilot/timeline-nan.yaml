type: timeline
commands:
  - {t: .nan, forward: 1e300}

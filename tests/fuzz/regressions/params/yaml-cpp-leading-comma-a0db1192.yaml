, forward::
   2e30ands:
  - {t: .n(an+, forward::
   2e300}

filter:
  order: 2
  cutoff_hz: 6.0

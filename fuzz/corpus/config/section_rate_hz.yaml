rate_hz: 120.0

{method: paper, rate_hz: 60.0, side: left}

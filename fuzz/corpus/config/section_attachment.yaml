attachment:
  l_t_m: 0.0225
  d_t_m: 0.05

tags:
  family: tag36h11
  size_m: 0.04
  left_ids: [0, 1]
  right_ids: [2, 3]

detector:
  decimate: 1.5
  blur_sigma: 0.0
  threads: 1
  refine_edges: true
  sharpening: 0.25
  max_hamming: 1
  min_decision_margin: 20.0

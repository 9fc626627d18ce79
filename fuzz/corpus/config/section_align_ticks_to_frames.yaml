align_ticks_to_frames: true

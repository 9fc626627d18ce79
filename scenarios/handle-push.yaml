# A hard push on the handle mid-walk (150 N forward and down, as in falling onto the cane),
# and a stumble later: the handle-force safety rule must brake and hold.
name: handle-push
description: "40 m straight; a 150 N push on the handle at 12 s for 1.5 s; a stumble at 25 s"
path:
  - {name: straight, type: line, length_m: 40.0}
speed: {mode: subject, trial: path1}
events:
  - {type: push, t_s: 12.0, duration_s: 1.5, force_n: [120.0, 40.0, -80.0]}
  - {type: stumble, t_s: 25.0, lurch_m: [0.15, -0.08]}

# Safety: the user stops and falls onto the cane: a hard load on the handle (150 N
# forward, sideways and down, 1.5 s) brakes the robot at once and holds it until the load
# eases; the user then walks on and the robot follows again. Later a stumble (a lurch of the
# pelvis) while walking.
name: handle-push
description: "40 m straight; the user stops at 12 s and loads the handle hard; a stumble at 25 s"
path:
  - {name: straight, type: line, length_m: 40.0}
speed: {mode: subject, trial: path1}
events:
  - {type: stop, t_s: 12.0, duration_s: 5.0}
  - {type: push, t_s: 12.5, duration_s: 1.5, force_n: [120.0, 40.0, -80.0]}
  - {type: stumble, t_s: 25.0, lurch_m: [0.15, -0.08]}

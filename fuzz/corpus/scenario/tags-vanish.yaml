# Safety: the user's tags vanish. First for 0.3 s while walking (shorter than
# safety.lost_timeout_s: the estimator bridges it and the robot keeps following), then for
# 2 s while the user has stopped to wait (a bag in front of the calves, say): the robot finds
# no leg for lost_timeout_s, makes a controlled stop, and follows again once the legs are
# seen steadily and the user walks on. (A user who walks away while unseen is out of sight
# when the tags come back: the robot then stays stopped, which is the safe outcome.)
name: tags-vanish
description: "40 m straight; tags hidden 0.3 s while walking, then 2 s while the user waits"
path:
  - {name: straight, type: line, length_m: 40.0}
speed: {mode: subject, trial: path1}
events:
  - {type: hide_tags, t_s: 8.0, duration_s: 0.3, leg: both}
  - {type: stop, t_s: 14.0, duration_s: 6.0}
  - {type: hide_tags, t_s: 16.0, duration_s: 2.0, leg: both}

# Both legs' tags hidden for 2 s mid-walk (a coat, a bag): the lost-user rule must act.
name: tags-vanish
description: "40 m straight at the subject's speed; all tags hidden from 15 s for 2 s"
path:
  - {name: straight, type: line, length_m: 40.0}
speed: {mode: subject, trial: path1}
events:
  - {type: hide_tags, t_s: 15.0, duration_s: 2.0, leg: both}

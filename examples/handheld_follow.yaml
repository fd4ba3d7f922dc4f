# A hand-held camera follows a walking person from behind for four seconds, then arcs
# round to its left side.
subject: {class: human, motion: linear}
style: handheld
segments:
  - movement: {type: follow}
    duration_s: 4
  - movement: {type: arcRight, amount: large}

# Start wide, slowly push in to a medium shot, hold; cut to a close-up from behind and
# crane up 30 degrees. A car drives on a straight line; the camera rides with it.
subject: {class: car, motion: linear}
fps: 24
initial: {shot_size: longShot, camera_angle: low}
segments:
  - movement: {type: dollyIn, pace: slow}
    final: {shot_size: mediumShot}
  - movement: {type: static}
    duration_s: 1.5
  - cut: true
    initial: {shot_size: closeUp, subject_view: back}
    movement: {type: craneUp, amount: {angle_deg: 30}}

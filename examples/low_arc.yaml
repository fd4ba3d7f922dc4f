# A low-angle arc round a standing human, from the front round to its right side (the camera moves to its own left).
initial:
  camera_angle: low
  shot_size: fullShot
  subject_view: front
  subject_framing: center
movement:
  type: arcLeft
  speed: smoothStartStop
final:
  subject_view: right
subject:
  class: human
  motion: static
frames: 60
fps: 30

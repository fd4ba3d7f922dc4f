# A low-angle arc round a walking human, ending on a close-up from the front left.
initial:
  camera_angle: low
  shot_size: fullShot
  subject_view: front
  subject_framing: center
movement:
  type: arcLeft
  speed: smoothStartStop
final:
  shot_size: closeUp
subject:
  class: human
  motion: static
frames: 60
fps: 30

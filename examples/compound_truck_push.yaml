# A compound move: the camera trucks right and pushes in at the same time (the E.T.
# caption "the camera trucks right and pushes in"), slowly, around a standing person.
subject: {class: human}
initial: {shot_size: fullShot, camera_angle: eye, subject_view: threeQuarterFrontLeft}
segments:
  - movement: {type: [truckRight, dollyIn], pace: slow, amount: medium}

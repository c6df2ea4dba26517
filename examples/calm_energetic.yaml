# The same gesture twice, calm then energetic: the right hand gathers in front
# of the chest as a fist, then opens outward at shoulder height, palm up.
# Expressivity changes how the hand moves, not where it goes.
name: calm then energetic
gestures:
  - name: offering, calm
    expressivity: calm
    targets:
      - {hand: right, at: 0.0, place: chest right near, palm: inward, shape: fist}
      - {hand: right, at: 1.0, place: shoulder right far, palm: up, shape: open}

  - name: offering, energetic
    expressivity: energetic
    targets:
      - {hand: right, at: 0.0, place: chest right near, palm: inward, shape: fist}
      - {hand: right, at: 1.0, place: shoulder right far, palm: up, shape: open}

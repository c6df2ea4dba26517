# Two hands.  "hand: both" gives the right hand the target as written and the
# left hand its mirror image; the two share a sync label (the one given, or an
# automatic one) and arrive together.
name: both hands
gestures:
  - name: both hands forward, palms facing
    targets:
      - {hand: both, place: chest right far, palm: inward, shape: flat, sync: together}

  - name: both hands up in front of the shoulders
    targets:
      - {hand: both, place: shoulder right near, palm: forward, shape: open}

  - name: different targets, arriving together
    targets:
      - {hand: right, place: chin right near, palm: inward, shape: point, sync: meet}
      - {hand: left, place: chest left far, palm: up, shape: flat, sync: meet}

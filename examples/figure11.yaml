# Paper figure 11: a target is a wrist position, a palm orientation and a hand
# shape.  First the right hand goes forward at chest height, palm down, in a
# V shape; then the left hand comes up in front of the left shoulder, given as
# raw coordinates, palm facing the midline, hand flat.
name: figure 11
gestures:
  - name: right hand forward, palm down, V
    targets:
      - hand: right
        place: chest right far
        palm: down
        shape: V

  - name: left hand up, palm inward, flat
    targets:
      - hand: left
        position: [-0.20, 0.35, 1.35]   # metres: x right, y forward, z up
        palm: inward
        shape: flat

# Pointing with co-articulation: the right hand points at three places in
# turn.  Each target is handed over 0.5 s after the previous one, before the
# hand has reached it, so the movement bends towards the next place instead of
# stopping at each one.
name: pointing at three places
gestures:
  - name: point right, ahead, then low right
    hold: 0.6
    targets:
      - {hand: right, at: 0.0, place: shoulder right far, palm: down, shape: point}
      - {hand: right, at: 0.5, place: shoulder centre far}
      - {hand: right, at: 1.0, place: chest right far}

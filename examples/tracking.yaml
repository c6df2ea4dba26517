# A moving target: the right hand first goes to where the target starts, then
# follows it along a path of timed points (seconds from the moment the target
# is handed over); the target moves in straight lines between the points and
# stays at the last one.
name: tracking a moving target
gestures:
  - name: get ready
    hold: 0.2
    targets:
      - {hand: right, place: chest right far, palm: forward, shape: point}

  - name: follow the target
    timeout: 6
    targets:
      - hand: right
        path:
          - {t: 0.0, place: chest right far}
          - {t: 1.0, place: shoulder right far}
          - {t: 2.0, place: shoulder centre far}
          - {t: 3.0, position: [0.05, 0.40, 1.30]}

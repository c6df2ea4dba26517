# A gesture sequence as a user would write one: hands that meet, an offering, a target across the body
# beyond reach, small adjustments, rests.
name: a story told with the hands
gestures:
  - name: both hands meet in front of the chest
    targets:
      - {hand: both, place: chest centre far, shape: flat}
  - name: offering, palms up
    targets:
      - {hand: both, place: waist right far, palm: up, shape: open}
  - name: right hand high and far, left hand low
    targets:
      - {hand: right, place: head right far, palm: forward, shape: open, sync: a}
      - {hand: left, place: waist left near, palm: down, shape: relaxed, sync: a}
  - name: point across
    targets:
      - {hand: right, place: chest left far, palm: down, shape: point}
  - name: small adjustment
    targets:
      - {hand: right, place: chest left near, shape: point}
  - name: rest
    targets:
      - {hand: both, rest: true}
  - name: both hands meet at the chin
    targets:
      - {hand: both, place: chin centre near, palm: inward, shape: flat}
  - name: hands apart wide
    targets:
      - {hand: both, place: shoulder right far, palm: outward, shape: open}
  - name: left alone to the head
    targets:
      - {hand: left, place: head left near, palm: inward, shape: fist}
  - name: rest again
    targets:
      - {hand: both, rest: true}

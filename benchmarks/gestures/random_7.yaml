# 40 gestures at random (seed 7): one hand or both, reachable named places, palms and shapes at random, rests.
name: random gestures (seed 7)
gestures:
  - name: g0 both chest centre near
    targets:
      - {hand: both, place: chest centre near, shape: relaxed}
  - name: g1 left head left far
    targets:
      - {hand: left, place: head left far, shape: flat}
  - name: g2 left shoulder centre near
    targets:
      - {hand: left, place: shoulder centre near, shape: point}
  - name: g3 right waist right near
    targets:
      - {hand: right, place: waist right near, shape: point, palm: up}
  - name: g4 right chin right far
    targets:
      - {hand: right, place: chin right far, shape: open, palm: back}
  - name: rest 5
    targets:
      - {hand: both, rest: true}
  - name: g6 both chest centre far
    targets:
      - {hand: both, place: chest centre far, shape: pinch}
  - name: g7 left chest left near
    targets:
      - {hand: left, place: chest left near, shape: V, palm: forward}
  - name: g8 both shoulder right far
    targets:
      - {hand: both, place: shoulder right far, shape: point}
  - name: g9 both chest right near
    targets:
      - {hand: both, place: chest right near, shape: fist, palm: forward}
  - name: g10 left head centre near
    targets:
      - {hand: left, place: head centre near, shape: fist}
  - name: g11 left chest centre far
    targets:
      - {hand: left, place: chest centre far, shape: pinch, palm: forward}
  - name: g12 left waist left near
    targets:
      - {hand: left, place: waist left near, shape: relaxed, palm: outward}
  - name: g13 both chest centre far
    targets:
      - {hand: both, place: chest centre far, shape: pinch}
  - name: g14 left chin left far
    targets:
      - {hand: left, place: chin left far, shape: pinch, palm: back}
  - name: g15 right waist centre near
    targets:
      - {hand: right, place: waist centre near, shape: V, palm: down}
  - name: g16 right chin centre far
    targets:
      - {hand: right, place: chin centre far, shape: point, palm: forward}
  - name: g17 right shoulder right far
    targets:
      - {hand: right, place: shoulder right far, shape: pinch}
  - name: g18 both shoulder left near
    targets:
      - {hand: both, place: shoulder left near, shape: V, palm: forward}
  - name: g19 left shoulder left near
    targets:
      - {hand: left, place: shoulder left near, shape: relaxed}
  - name: g20 both chin right near
    targets:
      - {hand: both, place: chin right near, shape: relaxed, palm: forward}
  - name: g21 both shoulder centre far
    targets:
      - {hand: both, place: shoulder centre far, shape: V}
  - name: rest 22
    targets:
      - {hand: both, rest: true}
  - name: rest 23
    targets:
      - {hand: both, rest: true}
  - name: g24 both chin centre near
    targets:
      - {hand: both, place: chin centre near, shape: point, palm: down}
  - name: g25 both head right far
    targets:
      - {hand: both, place: head right far, shape: fist}
  - name: g26 both head right far
    targets:
      - {hand: both, place: head right far, shape: fist, palm: forward}
  - name: g27 left chin left far
    targets:
      - {hand: left, place: chin left far, shape: open}
  - name: g28 both shoulder centre near
    targets:
      - {hand: both, place: shoulder centre near, shape: point, palm: forward}
  - name: g29 left chest centre far
    targets:
      - {hand: left, place: chest centre far, shape: relaxed, palm: forward}
  - name: rest 30
    targets:
      - {hand: both, rest: true}
  - name: g31 both head centre far
    targets:
      - {hand: both, place: head centre far, shape: open, palm: down}
  - name: rest 32
    targets:
      - {hand: both, rest: true}
  - name: g33 right head right far
    targets:
      - {hand: right, place: head right far, shape: pinch}
  - name: g34 right shoulder centre far
    targets:
      - {hand: right, place: shoulder centre far, shape: point}
  - name: g35 left shoulder left near
    targets:
      - {hand: left, place: shoulder left near, shape: pinch, palm: outward}
  - name: g36 both chest right far
    targets:
      - {hand: both, place: chest right far, shape: point, palm: down}
  - name: g37 left waist left near
    targets:
      - {hand: left, place: waist left near, shape: open}
  - name: g38 both head centre near
    targets:
      - {hand: both, place: head centre near, shape: fist, palm: inward}
  - name: g39 right head centre far
    targets:
      - {hand: right, place: head centre far, shape: flat, palm: up}

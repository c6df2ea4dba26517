# 40 gestures at random (seed 11): one hand or both, reachable named places, palms and shapes at random, rests.
name: random gestures (seed 11)
gestures:
  - name: g0 left shoulder centre near
    targets:
      - {hand: left, place: shoulder centre near, shape: pinch}
  - name: g1 left head left near
    targets:
      - {hand: left, place: head left near, shape: open}
  - name: g2 left head centre near
    targets:
      - {hand: left, place: head centre near, shape: relaxed}
  - name: g3 right chest right near
    targets:
      - {hand: right, place: chest right near, shape: pinch, palm: forward}
  - name: g4 right chin left near
    targets:
      - {hand: right, place: chin left near, shape: point}
  - name: g5 both waist right near
    targets:
      - {hand: both, place: waist right near, shape: relaxed, palm: outward}
  - name: g6 left chin centre far
    targets:
      - {hand: left, place: chin centre far, shape: relaxed, palm: back}
  - name: g7 both chin left near
    targets:
      - {hand: both, place: chin left near, shape: point, palm: back}
  - name: rest 8
    targets:
      - {hand: both, rest: true}
  - name: g9 left shoulder centre near
    targets:
      - {hand: left, place: shoulder centre near, shape: V, palm: down}
  - name: rest 10
    targets:
      - {hand: both, rest: true}
  - name: g11 right chin right far
    targets:
      - {hand: right, place: chin right far, shape: fist}
  - name: g12 left shoulder right near
    targets:
      - {hand: left, place: shoulder right near, shape: pinch, palm: outward}
  - name: g13 left head left near
    targets:
      - {hand: left, place: head left near, shape: open, palm: inward}
  - name: rest 14
    targets:
      - {hand: both, rest: true}
  - name: g15 both chin left near
    targets:
      - {hand: both, place: chin left near, shape: fist, palm: up}
  - name: rest 16
    targets:
      - {hand: both, rest: true}
  - name: g17 right waist right near
    targets:
      - {hand: right, place: waist right near, shape: open, palm: inward}
  - name: g18 both head right far
    targets:
      - {hand: both, place: head right far, shape: flat, palm: down}
  - name: g19 right chin centre far
    targets:
      - {hand: right, place: chin centre far, shape: open, palm: down}
  - name: g20 both head right near
    targets:
      - {hand: both, place: head right near, shape: V, palm: forward}
  - name: g21 both head right far
    targets:
      - {hand: both, place: head right far, shape: relaxed, palm: outward}
  - name: g22 left shoulder left near
    targets:
      - {hand: left, place: shoulder left near, shape: pinch, palm: inward}
  - name: g23 left head centre near
    targets:
      - {hand: left, place: head centre near, shape: point, palm: outward}
  - name: g24 right chin centre near
    targets:
      - {hand: right, place: chin centre near, shape: fist, palm: outward}
  - name: g25 right chin centre far
    targets:
      - {hand: right, place: chin centre far, shape: flat}
  - name: g26 right shoulder right far
    targets:
      - {hand: right, place: shoulder right far, shape: point, palm: outward}
  - name: g27 left head centre far
    targets:
      - {hand: left, place: head centre far, shape: relaxed, palm: down}
  - name: g28 both chin right far
    targets:
      - {hand: both, place: chin right far, shape: flat}
  - name: g29 both shoulder left near
    targets:
      - {hand: both, place: shoulder left near, shape: relaxed}
  - name: rest 30
    targets:
      - {hand: both, rest: true}
  - name: g31 left shoulder right near
    targets:
      - {hand: left, place: shoulder right near, shape: pinch, palm: back}
  - name: g32 both shoulder right far
    targets:
      - {hand: both, place: shoulder right far, shape: fist}
  - name: g33 left head centre near
    targets:
      - {hand: left, place: head centre near, shape: open, palm: forward}
  - name: g34 left chin left far
    targets:
      - {hand: left, place: chin left far, shape: V, palm: inward}
  - name: rest 35
    targets:
      - {hand: both, rest: true}
  - name: g36 both chin right near
    targets:
      - {hand: both, place: chin right near, shape: open, palm: down}
  - name: g37 both head centre near
    targets:
      - {hand: both, place: head centre near, shape: V, palm: down}
  - name: g38 left shoulder right near
    targets:
      - {hand: left, place: shoulder right near, shape: fist}
  - name: g39 both chin centre far
    targets:
      - {hand: both, place: chin centre far, shape: V, palm: down}

# Drawing: the right hand traces an ellipse 30 cm wide and 15 cm high in front of the
# chest, through eight via-points given without times. The curve through them is
# smooth, and the hand's speed along it follows the two-thirds power law of drawing
# movements (slower where the curve turns sharply), from rest to rest.
name: drawing an ellipse
gestures:
  - name: get ready
    hold: 0.2
    targets:
      - {hand: right, position: [0.25, 0.40, 1.20], palm: forward, shape: point}

  - name: draw the ellipse
    hold: 0.5
    targets:
      - hand: right
        path:
          - {position: [0.25, 0.40, 1.20]}
          - {position: [0.206, 0.40, 1.253]}
          - {position: [0.10, 0.40, 1.275]}
          - {position: [-0.006, 0.40, 1.253]}
          - {position: [-0.05, 0.40, 1.20]}
          - {position: [-0.006, 0.40, 1.147]}
          - {position: [0.10, 0.40, 1.125]}
          - {position: [0.206, 0.40, 1.147]}
          - {position: [0.25, 0.40, 1.20]}

"""One gesture built in Python, played on the character and written as a video, a BVH and stills.

    python examples/one_gesture.py [OUT_DIR]

The right hand goes to the chest, palm inward, in a V shape, while the left
hand goes to the chin, palm down, flat; both targets share a sync label so
that the two hands arrive together.  The arms are driven by GSMM here
(no learned maps needed); pass the maps of ``asmm.character.cache.wrist_maps``
to ``animate`` for ASMM.
"""

import sys

from asmm.animation import animate
from asmm.character.body import Character
from asmm.gestures import Gesture, HandTarget, MotorProgram, hand_shape, palm_direction, place_position

OUT_DIR = "out/one_gesture"
FPS = 25


def main(out_dir=OUT_DIR):
    character = Character()
    right = HandTarget("right", position=place_position(character, "chest right near"), palm=palm_direction("inward"),
                       shape=hand_shape("V"), label="chest, palm inward, V", sync="together")
    left = HandTarget("left", position=place_position(character, "chin left near"), palm=palm_direction("down", "left"),
                      shape=hand_shape("flat"), label="chin, palm down, flat", sync="together")
    program = MotorProgram([Gesture("chest and chin", [right, left])], name="one gesture")
    result = animate(program, out_dir, character=character, gif=False, fps=FPS)
    for target in result.summary["targets"]:
        print(f"{target['label']}: wrist {1000 * target['wrist_error_m']:.1f} mm from its target")
    print(f"wrote {', '.join(p.name for p in result.files.values())} to {out_dir}")


if __name__ == "__main__":
    main(*sys.argv[1:2])

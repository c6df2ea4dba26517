"""The live viewer: the character in a browser, following targets in real time (``asmm live``, needs ``asmm[live]``)."""

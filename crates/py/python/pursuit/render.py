"""``render_mode="human"``: the Rust-drawn frame shown in a pygame window (pygame is an
optional dependency, ``pip install pursuit[human]``)."""

from __future__ import annotations

import time

import numpy as np


class HumanWindow:
    """A window that shows one frame per call, at most ``fps`` frames per second."""

    def __init__(self, width: int, height: int, fps: int):
        try:
            import pygame
        except ImportError as e:
            raise ImportError("render_mode='human' needs pygame: pip install 'pursuit[human]' (or pygame-ce)") from e
        self._pygame = pygame
        pygame.display.init()
        pygame.display.set_caption("pursuit")
        self._screen = pygame.display.set_mode((width, height))
        self._period = 1.0 / fps
        self._last = 0.0

    def show(self, frame: np.ndarray) -> None:
        pygame = self._pygame
        pygame.event.pump()
        # surfarray is indexed (x, y); the frame is (row, column).
        pygame.surfarray.blit_array(self._screen, np.ascontiguousarray(frame.transpose(1, 0, 2)))
        pygame.display.flip()
        wait = self._period - (time.monotonic() - self._last)
        if wait > 0:
            time.sleep(wait)
        self._last = time.monotonic()

    def close(self) -> None:
        self._pygame.display.quit()

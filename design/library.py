"""The designs of one library: every kernel the spec asks for, by family name.

compassgen.pipeline.design_library fills it by walking the kernel registry
(compassgen/kernels.py); this module only holds the result."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from .smoothing import SmoothingDesign
from .spec import Spec
from .target import TargetDesign, design_target


@dataclass(frozen=True)
class LibraryDesign:
    spec: Spec
    kernels: Mapping[str, Any]        # family name -> design, only the present ones, generation order
    families: tuple[str, ...] = ()    # every family name the registry knows

    @property
    def prefix(self) -> str:
        return self.spec.library.prefix

    @property
    def target(self) -> TargetDesign:
        """The core the library is generated for (the spec's [target]; generic without one)."""
        return design_target(self.spec.target)

    @property
    def smoothing(self) -> tuple[SmoothingDesign, ...]:
        """The thesis's software filters of this library, in generation order."""
        return tuple(d for d in self.kernels.values() if isinstance(d, SmoothingDesign))

    def __getitem__(self, name: str) -> Any:
        return self.kernels[name]

    def get(self, name: str) -> Any:
        return self.kernels.get(name)

    def __getattr__(self, name: str) -> Any:
        # designs.fir, designs.heading ...: None for a known family the spec leaves out.
        if name in self.__dict__.get("families", ()):
            return self.kernels.get(name)
        raise AttributeError(name)

#!/usr/bin/env python3
"""Writes a tiny TorchScript text tower for tests/models/text_encoder_test.cpp.

The module has the signature models/torchscript_text_tower.h expects:
    forward(ids: Tensor[B, L] int64, padding: Tensor[B, L] bool) -> (Tensor[B, D], Tensor[B, L, D])
Word features are an embedding of the ids (plus a linear layer); the sentence feature is their
mean over the non-padding positions, so the test can check padding handling exactly.

usage: make_text_tower.py OUT.pt --vocab N --width D [--seed S] [--bad]
  --bad  writes a module with the wrong signature (returns one tensor), for the refusal test.
Exit codes: 0 written, 3 torch is not installed (the test skips), 2 usage error.
"""
import argparse
import sys

try:
    import torch
except ImportError:
    print("make_text_tower.py: python3-torch is not installed", file=sys.stderr)
    sys.exit(3)
from typing import Tuple


class TinyTower(torch.nn.Module):
    def __init__(self, vocab: int, width: int):
        super().__init__()
        self.embed = torch.nn.Embedding(vocab, width)
        self.proj = torch.nn.Linear(width, width)

    def forward(self, ids: torch.Tensor, padding: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        words = self.proj(self.embed(ids))
        keep = (~padding).to(words.dtype).unsqueeze(-1)
        sentence = (words * keep).sum(1) / keep.sum(1).clamp(min=1.0)
        return sentence, words


class BadTower(torch.nn.Module):
    def __init__(self, vocab: int, width: int):
        super().__init__()
        self.embed = torch.nn.Embedding(vocab, width)

    def forward(self, ids: torch.Tensor, padding: torch.Tensor) -> torch.Tensor:
        return self.embed(ids)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("out")
    parser.add_argument("--vocab", type=int, required=True)
    parser.add_argument("--width", type=int, required=True)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--bad", action="store_true")
    args = parser.parse_args()
    torch.manual_seed(args.seed)
    module = (BadTower if args.bad else TinyTower)(args.vocab, args.width)
    torch.jit.script(module.eval()).save(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

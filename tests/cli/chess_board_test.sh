#!/bin/bash
# tests/cli/chess_board_test.sh SOURCE_DIR: tools/make_chess_board.py makes scenes/chess/ reproducibly: run again
# into a temporary folder, it writes the committed files byte for byte.
src=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 "$src/tools/make_chess_board.py" 0.0062 "$src/scenes/chess_set" "$tmp/chess" >/dev/null || { echo "FAIL: the tool failed"; exit 1; }
for f in chess.gltf chess_board.bin; do
  cmp -s "$tmp/chess/$f" "$src/scenes/chess/$f" || { echo "FAIL: scenes/chess/$f is not what the tool makes"; exit 1; }
done
echo "chess board: the tool remakes scenes/chess/ byte for byte"

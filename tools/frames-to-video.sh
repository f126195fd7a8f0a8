#!/usr/bin/env bash
# Turns a frame sequence (scene-linear EXR frames of `relray render --worldline`) into an
# MP4 video and, optionally, a contact sheet PNG, through relray's display transform
# (`relray display`: OpenColorIO, sRGB display; docs/display.md).
#
# Every frame is shown at ONE exposure, so brightness changes between frames are real (the
# searchlight effect), not the auto exposure hunting: --exposure EV, or by default the EV
# that `relray display` chooses automatically for the key frame (the middle frame unless
# --key-frame says otherwise), printed so that it can be reused.
#
# usage: tools/frames-to-video.sh [options] -o OUT.mp4 FRAME.exr...
#   -o, --output OUT.mp4   the video (H.264, yuv420p; written under a temporary name, then renamed)
#   --fps R                video frame rate (default 24)
#   --exposure EV          display exposure for every frame (default: automatic on the key frame)
#   --key-frame N          0-based index into the frames given, for the automatic exposure
#   --view NAME            display view: standard (default), filmic or raw
#   --sheet SHEET.png      also write a contact sheet of --sheet-count frames, evenly spaced
#   --sheet-count N        frames on the contact sheet (default 6, at most the frames given)
#   --sheet-columns C      columns of the contact sheet (default 3)
#   --relray PATH          the relray binary (default: build/relray, else relray on PATH)
# The frames are taken in the order given (a shell glob such as out/f.*.exr sorts
# zero-padded numbers correctly). Needs ffmpeg and oiiotool (tools/install-deps.sh).
set -euo pipefail

die() { echo "frames-to-video: error: $*" >&2; exit 1; }

out="" fps=24 exposure="" key="" view=standard sheet="" sheet_count=6 sheet_cols=3 relray=""
frames=()
while [ $# -gt 0 ]; do
  case "$1" in
    -o|--output) out="$2"; shift 2 ;;
    --fps) fps="$2"; shift 2 ;;
    --exposure) exposure="$2"; shift 2 ;;
    --key-frame) key="$2"; shift 2 ;;
    --view) view="$2"; shift 2 ;;
    --sheet) sheet="$2"; shift 2 ;;
    --sheet-count) sheet_count="$2"; shift 2 ;;
    --sheet-columns) sheet_cols="$2"; shift 2 ;;
    --relray) relray="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) frames+=("$1"); shift ;;
  esac
done
[ -n "$out" ] || die "no output video: give -o OUT.mp4"
case "$out" in *.mp4) ;; *) die "'$out': the video name must end in .mp4" ;; esac
[ ${#frames[@]} -gt 0 ] || die "no frames given"
for f in "${frames[@]}"; do [ -f "$f" ] || die "'$f': no such frame file"; done
[[ "$fps" =~ ^[0-9]+([.][0-9]+)?$ ]] && [ "$fps" != 0 ] || die "--fps: expected a number > 0, got '$fps'"
[[ "$sheet_count" =~ ^[1-9][0-9]*$ ]] || die "--sheet-count: expected a whole number >= 1"
[[ "$sheet_cols" =~ ^[1-9][0-9]*$ ]] || die "--sheet-columns: expected a whole number >= 1"
if [ -z "$relray" ]; then
  here="$(cd "$(dirname "$0")/.." && pwd)"
  if [ -x "$here/build/relray" ]; then relray="$here/build/relray"; else relray="$(command -v relray || true)"; fi
fi
[ -n "$relray" ] && [ -x "$relray" ] || die "no relray binary (build it, or give --relray PATH)"
command -v ffmpeg >/dev/null || die "ffmpeg not found (sudo apt-get install ffmpeg, or tools/install-deps.sh)"
command -v oiiotool >/dev/null || die "oiiotool not found (sudo apt-get install openimageio-tools)"

n=${#frames[@]}
tmp="$(mktemp -d)"
# The finished files are first written next to their final names, then renamed (a rename
# within one folder is atomic), so an interrupted run never leaves a partial video or sheet.
part_video="$(dirname "$out")/.$(basename "$out").part$$.mp4"
part_sheet="${sheet:+$(dirname "$sheet")/.$(basename "$sheet").part$$.png}"
trap 'rm -rf "$tmp" "$part_video" ${part_sheet:+"$part_sheet"}' EXIT

if [ -z "$exposure" ]; then
  k="${key:-$((n / 2))}"
  [[ "$k" =~ ^[0-9]+$ ]] && [ "$k" -lt "$n" ] || die "--key-frame: expected 0 to $((n - 1)), got '$k'"
  line="$("$relray" display "${frames[$k]}" "$tmp/key.png" --view "$view")"
  exposure="$(sed -n 's/.*reuse with --exposure \([-0-9.e+]*\).*/\1/p' <<<"$line")"
  [ -n "$exposure" ] || die "could not read the automatic exposure from: $line"
  echo "exposure EV $exposure (automatic on key frame $k, ${frames[$k]}); reuse with --exposure $exposure"
fi

clipped=0
for i in "${!frames[@]}"; do
  png="$tmp/$(printf '%06d' "$i").png"
  line="$("$relray" display "${frames[$i]}" "$png" --exposure "$exposure" --view "$view")"
  c="$(sed -n 's/.* \([0-9]*\) clipped.*/\1/p' <<<"$line")"
  clipped=$((clipped + ${c:-0}))
done

# yuv420p needs even sizes: pad by one pixel where the frame is odd.
ffmpeg -loglevel error -y -framerate "$fps" -i "$tmp/%06d.png" \
  -vf "pad=ceil(iw/2)*2:ceil(ih/2)*2" -c:v libx264 -pix_fmt yuv420p -crf 18 \
  -metadata comment="relray frames, display exposure EV $exposure, view $view" "$part_video"
mv -f "$part_video" "$out"
echo "video: $n frames at $fps fps, exposure EV $exposure, view $view, $clipped pixels clipped in all -> $out"

if [ -n "$sheet" ]; then
  case "$sheet" in *.png) ;; *) die "'$sheet': the contact sheet name must end in .png" ;; esac
  m=$((sheet_count < n ? sheet_count : n))
  cols=$((sheet_cols < m ? sheet_cols : m))
  rows=$(((m + cols - 1) / cols))
  font=""
  for f in /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf /usr/share/fonts/TTF/DejaVuSans.ttf; do
    [ -f "$f" ] && font="$f" && break
  done
  tiles=()
  for j in $(seq 0 $((m - 1))); do
    # Evenly spaced, first and last included.
    i=$((m > 1 ? j * (n - 1) / (m - 1) : 0))
    tile="$tmp/tile$j.png"
    label="$(basename "${frames[$i]}")"
    beta="$(oiiotool --info -v "${frames[$i]}" | sed -n 's/^ *relray:beta_magnitude: //p')"
    [ -n "$beta" ] && label="$label  beta $beta"
    if [ -n "$font" ]; then
      oiiotool "$tmp/$(printf '%06d' "$i").png" --text:x=8:y=24:size=18:color=1,1,1:font="$font" "$label" -o "$tile"
    else
      cp "$tmp/$(printf '%06d' "$i").png" "$tile"
    fi
    tiles+=("$tile")
    echo "sheet tile $((j + 1)): ${frames[$i]}${beta:+ (beta $beta)}"
  done
  oiiotool "${tiles[@]}" --mosaic:pad=4 "${cols}x${rows}" -o "$part_sheet"
  mv -f "$part_sheet" "$sheet"
  echo "contact sheet: $m frames, ${cols}x${rows}${font:+, labelled} -> $sheet"
fi

#!/usr/bin/env bash
# Turns a frame sequence into an MP4 video and, optionally, a contact sheet PNG. The frames
# are either the display images of `relray render --worldline ... --display f.%04d.png`
# (already at one exposure for the whole sequence, chosen by relray and recorded in each
# image; docs/worldlines.md), used as they are, or scene-linear EXR frames, which go
# through relray's display transform (`relray display`: OpenColorIO, sRGB display;
# docs/display.md) here.
#
# Every frame is shown at ONE exposure, so brightness changes between frames are real (the
# searchlight effect), not the auto exposure hunting. PNG frames carry theirs (their
# relray:display_exposure must agree). For EXR frames: --exposure EV, or by default the
# EV that `relray display` chooses automatically for the key frame (the middle frame unless
# --key-frame says otherwise), printed so that it can be reused.
#
# usage: tools/frames-to-video.sh [options] -o OUT.mp4 FRAME.png...|FRAME.exr...
#   -o, --output OUT.mp4   the video (H.264, yuv420p; written under a temporary name, then renamed)
#   --fps R                video frame rate (default 24)
#   --exposure EV          EXR frames: display exposure for every frame (default: automatic on the key frame)
#   --key-frame N          EXR frames: 0-based index into the frames given, for the automatic exposure
#   --view NAME            EXR frames: display view: standard (default), filmic or raw
#   --sheet SHEET.png      also write a contact sheet of --sheet-count frames, evenly spaced
#   --sheet-count N        frames on the contact sheet (default 6, at most the frames given)
#   --sheet-columns C      columns of the contact sheet (default 3)
#   --relray PATH          the relray binary (default: build/relray, else relray on PATH)
# The frames are taken in the order given (a shell glob such as out/f.*.png sorts
# zero-padded numbers correctly). The sheet's labels (file name and beta) are sized to the
# frames. Needs ffmpeg and oiiotool (tools/install-deps.sh).
set -euo pipefail

die() { echo "frames-to-video: error: $*" >&2; exit 1; }

out="" fps=24 exposure="" key="" view=standard view_given="" sheet="" sheet_count=6 sheet_cols=3 relray=""
frames=()
while [ $# -gt 0 ]; do
  case "$1" in
    -o|--output) out="$2"; shift 2 ;;
    --fps) fps="$2"; shift 2 ;;
    --exposure) exposure="$2"; shift 2 ;;
    --key-frame) key="$2"; shift 2 ;;
    --view) view="$2"; view_given=1; shift 2 ;;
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
# PNG frames (display images) or EXR frames (scene-linear), not a mixture.
kind=""
for f in "${frames[@]}"; do
  case "$f" in *.png) k=png ;; *.exr) k=exr ;; *) die "'$f': expected frames ending in .png (relray render --display) or .exr" ;; esac
  [ -z "$kind" ] || [ "$kind" = "$k" ] || die "'$f': the frames are a mixture of .png and .exr; give one kind"
  kind="$k"
done
if [ "$kind" = png ]; then
  [ -z "$exposure$key$view_given" ] || die "--exposure, --key-frame and --view are for EXR frames: PNG frames are display images already (relray render --display chose their exposure)"
else
  [ -n "$relray" ] && [ -x "$relray" ] || die "no relray binary (build it, or give --relray PATH)"
fi
command -v ffmpeg >/dev/null || die "ffmpeg not found (sudo apt-get install ffmpeg, or tools/install-deps.sh)"
command -v oiiotool >/dev/null || die "oiiotool not found (sudo apt-get install openimageio-tools)"

n=${#frames[@]}
tmp="$(mktemp -d)"
# The finished files are first written next to their final names, then renamed (a rename
# within one folder is atomic), so an interrupted run never leaves a partial video or sheet.
part_video="$(dirname "$out")/.$(basename "$out").part$$.mp4"
part_sheet="${sheet:+$(dirname "$sheet")/.$(basename "$sheet").part$$.png}"
trap 'rm -rf "$tmp" "$part_video" ${part_sheet:+"$part_sheet"}' EXIT

# The display image of frame i, as $tmp/%06d.png for ffmpeg (a link to a PNG frame).
if [ "$kind" = png ]; then
  for i in "${!frames[@]}"; do
    ev="$(oiiotool --info -v "${frames[$i]}" | sed -n 's/^ *relray:display_exposure: "\{0,1\}\([^"]*\)"\{0,1\}$/\1/p')"
    [ -n "$ev" ] || die "'${frames[$i]}': no relray:display_exposure (not a display image of relray render --display)"
    [ -z "$exposure" ] || [ "$ev" = "$exposure" ] || die "'${frames[$i]}': display exposure EV $ev, other frames EV $exposure: render the sequence's display images at one exposure"
    exposure="$ev"
    ln -s "$(cd "$(dirname "${frames[$i]}")" && pwd)/$(basename "${frames[$i]}")" "$tmp/$(printf '%06d' "$i").png"
  done
  view="$(oiiotool --info -v "${frames[0]}" | sed -n 's/^ *relray:display_view: "\{0,1\}\([^"]*\)"\{0,1\}$/\1/p')"
  echo "exposure EV $exposure (the display images' own, one for all ${n} frames)"
  clipped="n/a (display images)"
else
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
fi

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
  # The frame size, for labels that fit it: "f.png : 40 x 24, 3 channel, ...".
  size_line="$(oiiotool --info "$tmp/000000.png")"
  fw="$(sed -n 's/.*: *\([0-9]*\) x *\([0-9]*\),.*/\1/p' <<<"$size_line")"
  fh="$(sed -n 's/.*: *\([0-9]*\) x *\([0-9]*\),.*/\2/p' <<<"$size_line")"
  [ -n "$fw" ] && [ -n "$fh" ] || die "could not read the frame size from: $size_line"
  tiles=()
  for j in $(seq 0 $((m - 1))); do
    # Evenly spaced, first and last included.
    i=$((m > 1 ? j * (n - 1) / (m - 1) : 0))
    tile="$tmp/tile$j.png"
    label="$(basename "${frames[$i]}")"
    beta="$(oiiotool --info -v "${frames[$i]}" | sed -n 's/^ *relray:beta_magnitude: "\{0,1\}\([^"]*\)"\{0,1\}$/\1/p')"
    [ -n "$beta" ] && label="$label  beta $beta"
    # Text size from the frame: at most an eighth of its height (18 px at 144 px and up),
    # and narrow enough for the label to fit the width (DejaVu Sans averages ~0.6 em per
    # character); a margin of 1/64 of the width, at least 1 px.
    margin=$((fw / 64 > 1 ? fw / 64 : 1))
    tsize=$((fh / 8 < 18 ? fh / 8 : 18))
    fit=$(((fw - 2 * margin) * 10 / (6 * ${#label})))
    [ "$fit" -lt "$tsize" ] && tsize=$fit
    [ "$tsize" -ge 1 ] || tsize=1
    if [ -n "$font" ]; then
      oiiotool "$tmp/$(printf '%06d' "$i").png" --text:x=$margin:y=$((margin + tsize)):size=$tsize:color=1,1,1:font="$font" "$label" -o "$tile"
    else
      cp "$tmp/$(printf '%06d' "$i").png" "$tile"
    fi
    tiles+=("$tile")
    echo "sheet tile $((j + 1)): ${frames[$i]}${beta:+ (beta $beta)}, label ${tsize} px"
  done
  oiiotool "${tiles[@]}" --mosaic:pad=4 "${cols}x${rows}" -o "$part_sheet"
  mv -f "$part_sheet" "$sheet"
  echo "contact sheet: $m frames, ${cols}x${rows}${font:+, labelled} -> $sheet"
fi

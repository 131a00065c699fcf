#!/bin/sh
# Build Seminator 2.0 against the Spot 2.13 shared libraries of the spottl wheel
# (see README.md).  Usage: benchmarks/seminator/build.sh SEMINATOR_GIT_DIR SPOT_GIT_DIR [WORK_DIR]
# The two arguments are git directories (bare clones are fine) of github.com/mklokocka/seminator
# and of a GitHub mirror of Spot; WORK_DIR defaults to ./seminator-build.
set -e
SEMINATOR_GIT=$1
SPOT_GIT=$2
WORK=${3:-seminator-build}
SEMINATOR_COMMIT=71c37be8f772bfdfe94c445e4ac4b9db6ebe3f83   # tag v2.0
SPOT_COMMIT=368eb6e0cd1e6c07fbe86bffe1e1783a17e2e87f        # vtramo/spot branch next (2.12.1.dev, the closest to 2.13)
LIBS=$(python -c 'import pathlib, spot; print(pathlib.Path(spot.__file__).parents[1] / "spottl.libs")')
SPOT_LIB=$(cd "$LIBS" && ls libspot-*.so.0.0.0)
BDD_LIB=$(cd "$LIBS" && ls libbddx-*.so.0.0.0)
rm -rf "$WORK" && mkdir -p "$WORK/src" "$WORK/spot" "$WORK/obj"
git --git-dir="$SEMINATOR_GIT" archive $SEMINATOR_COMMIT | tar x -C "$WORK/src"
git --git-dir="$SPOT_GIT" archive $SPOT_COMMIT spot buddy/src | tar x -C "$WORK/spot"
# configure's generated headers, written to match the wheel (32 acceptance sets, no threads)
cat > "$WORK/spot/spot/misc/_config.h" <<'EOH'
#ifndef _SPOT_MISC__CONFIG_H
#define _SPOT_MISC__CONFIG_H 1
#define SPOT_MAX_ACCSETS 32
#define SPOT_HAVE_TIMES 1
#define SPOT_HAVE_SCHED_GETCPU 1
#define SPOT_PACKAGE_VERSION "2.13"
#define SPOT_VERSION "2.13"
#endif
EOH
printf '#define PACKAGE_VERSION "2.0"\n#define PACKAGE_NAME "seminator"\n' > "$WORK/obj/config.h"
for f in "$WORK"/src/src/*.cpp; do
  g++ -std=c++17 -O2 -DNDEBUG -I"$WORK/obj" -I"$WORK/src/src" -I"$WORK/spot" -I"$WORK/spot/buddy/src" \
      -c "$f" -o "$WORK/obj/$(basename "$f" .cpp).o"
done
# --no-undefined: every Spot symbol Seminator calls must exist in the 2.13 library
g++ -o "$WORK/seminator" "$WORK"/obj/*.o -L"$LIBS" -l:"$SPOT_LIB" -l:"$BDD_LIB" \
    -Wl,-rpath,"$LIBS" -Wl,--no-undefined
"$WORK/seminator" --version

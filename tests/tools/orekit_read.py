"""Orekit reads pivot's OEM and AEM (docs/exports.md, "Opening the files"), offline.

    python orekit_read.py OEM AEM OUT.json

Orekit needs UTC's leap seconds and nothing else here: a data folder made in a temporary
directory holds one file, UTC-TAI.history, written from the IERS/IETF leap-second list that
Debian's tzdata ships (PIVOT_LEAP_SECONDS overrides its path). OUT.json gets, per OEM segment, the
first and the last state as Orekit holds them (m, m/s, the epochs in UTC), the AEM's attitude at
its first and last epoch (Hipparchus quaternion q0 scalar first), and the formation's relative
vectors at the end beside those Orekit's last attitude predicts from the start.
"""

import datetime
import json
import os
import shutil
import sys
import tempfile

LEAP_SECONDS = os.environ.get("PIVOT_LEAP_SECONDS", "/usr/share/zoneinfo/leap-seconds.list")


def utc_tai_history(leap_seconds_list, out):
    """Writes Orekit's UTC-TAI.history form of an IERS/IETF leap-seconds.list (NTP seconds since
    1900, TAI - UTC in seconds): one line per step, "1972  Jan.  1 - 1972  Jul.  1  10s", the
    last one open."""
    steps = []
    with open(leap_seconds_list, encoding="ascii") as f:
        for line in f:
            fields = line.split("#", 1)[0].split()
            if len(fields) >= 2:
                day = datetime.date(1900, 1, 1) + datetime.timedelta(days=int(fields[0]) // 86400)
                steps.append((day, int(fields[1])))
    if not steps:
        raise SystemExit(f"no leap seconds in {leap_seconds_list}")

    def date(d):
        return f"{d.year}  {d.strftime('%b')}. {d.day:2d}"

    with open(out, "w", encoding="ascii") as f:
        for k, (day, offset) in enumerate(steps):
            end = date(steps[k + 1][0]) if k + 1 < len(steps) else " " * 12
            f.write(f" {date(day)} - {end}  {offset}s\n")


def main(oem_path, aem_path, out_path):
    data_dir = tempfile.mkdtemp(prefix="pivot-orekit-data-")
    try:
        utc_tai_history(LEAP_SECONDS, os.path.join(data_dir, "UTC-TAI.history"))
        result = read(data_dir, oem_path, aem_path)
    finally:
        shutil.rmtree(data_dir, ignore_errors=True)
    with open(out_path, "w", encoding="utf-8") as f:
        json.dump(result, f)


def read(data_dir, oem_path, aem_path):
    # recipe: begin
    import orekit_jpype

    orekit_jpype.initVM()
    from java.io import File
    from org.orekit.data import DataContext, DataSource, DirectoryCrawler
    from org.orekit.files.ccsds.ndm import ParserBuilder

    # data_dir: orekit-data, or a folder holding only UTC-TAI.history (UTC's leap seconds).
    DataContext.getDefault().getDataProvidersManager().addProvider(DirectoryCrawler(File(data_dir)))
    # Free space: the centre of the scene frame pulls nothing (GM = 0).
    oem = ParserBuilder().withMu(0.0).buildOemParser().parseMessage(DataSource(oem_path))
    aem = ParserBuilder().buildAemParser().parseMessage(DataSource(aem_path))
    states = [(str(s.getMetadata().getObjectName()), s.getCoordinates()) for s in oem.getSegments()]
    attitude = aem.getSegments().get(0).getAngularCoordinates()
    # recipe: end
    from org.orekit.time import TimeScalesFactory

    utc = TimeScalesFactory.getUTC()

    def vec(v):
        return [v.getX(), v.getY(), v.getZ()]

    def state(pv):
        return {
            "epoch": pv.getDate().toStringWithoutUtcOffset(utc, 6),
            "position": vec(pv.getPosition()),
            "velocity": vec(pv.getVelocity()),
        }

    def turn(a):
        r = a.getRotation()
        return {
            "epoch": a.getDate().toStringWithoutUtcOffset(utc, 6),
            "q": [r.getQ0(), r.getQ1(), r.getQ2(), r.getQ3()],
        }

    segments = []
    for name, pvs in states:
        first, last = pvs.get(0), pvs.get(pvs.size() - 1)
        segments.append({"name": name, "count": pvs.size(),
                         "first": state(first), "last": state(last)})
    # A rigid formation: a spacecraft's offset from the first one, turned by the last attitude
    # (Orekit's rotation takes frame A's coordinates to the body's, so its inverse carries a
    # vector of the body as it was at the start to where it is), is its offset at the end.
    end = attitude.get(attitude.size() - 1).getRotation()
    lists = [pvs for _, pvs in states]
    p0 = [lists[0].get(0).getPosition(), lists[0].get(lists[0].size() - 1).getPosition()]
    rigid = []
    for pvs in lists[1:]:
        d0 = pvs.get(0).getPosition().subtract(p0[0])
        d1 = pvs.get(pvs.size() - 1).getPosition().subtract(p0[1])
        rigid.append({"predicted": vec(end.applyInverseTo(d0)), "actual": vec(d1)})
    return {
        "oem": segments,
        "aem": {
            "name": str(aem.getSegments().get(0).getMetadata().getObjectName()),
            "count": attitude.size(),
            "first": turn(attitude.get(0)),
            "last": turn(attitude.get(attitude.size() - 1)),
        },
        "rigid": rigid,
    }


if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit("usage: orekit_read.py OEM AEM OUT.json")
    main(*sys.argv[1:])

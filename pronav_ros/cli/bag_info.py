"""`pronav bag-info BAG`: topics, types, counts, duration and outcome of a recorded run."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from pronav_ros.bags.errors import BagError
from pronav_ros.bags.reader import Bag, read_bag
from pronav_ros.bags.run_data import RecordedRun

USER_ERRORS = (BagError,)
"""A bag that is missing, truncated or does not decode."""

EXIT_BAD_BAG = 2


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "bag-info",
        description="Read a bag whole (counts checked against its metadata) and summarize it. "
        f"Exit status {EXIT_BAD_BAG} on a missing, truncated or corrupt bag.",
    )
    parser.add_argument("bag", help="bag directory (with metadata.yaml)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")
    parser.set_defaults(func=main)


def summary(bag: Bag) -> dict[str, Any]:
    """What bag-info prints, as a JSON-able mapping."""
    run = RecordedRun.from_bag(bag)
    return {
        "path": str(bag.path),
        "duration": bag.duration,
        "messages": len(bag.messages),
        "topics": [
            {
                "name": topic.name,
                "type": topic.msgtype,
                "count": topic.count,
                "qos": [
                    f"{q.reliability.name.lower()}/{q.durability.name.lower()}/depth {q.depth}"
                    for q in topic.offered_qos
                ],
            }
            for topic in sorted(bag.topics.values(), key=lambda t: t.name)
        ],
        "world_file": run.world_file,
        "final_state": run.final_state(),
        "outcome": run.outcome_text(),
        "unfinished_parts": [str(path) for path in bag.unfinished_parts],
    }


def main(args: argparse.Namespace) -> int:
    try:
        info = summary(read_bag(args.bag))
    except BagError as error:
        print(f"pronav bag-info: error: {error}", file=sys.stderr)
        return EXIT_BAD_BAG
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f"bag:       {info['path']}")
    print(f"duration:  {info['duration']:.3f} s, {info['messages']} messages")
    width = max((len(topic["name"]) for topic in info["topics"]), default=5)
    for topic in info["topics"]:
        qos = ", ".join(topic["qos"]) or "qos not recorded"
        print(f"  {topic['name']:<{width}}  {topic['count']:>6}  {topic['type']}  [{qos}]")
    print(f"world:     {info['world_file'] or 'not recorded'}")
    print(f"outcome:   {info['outcome']}")
    for path in info["unfinished_parts"]:
        print(f"warning:   unfinished part {path} (writer killed): its messages are not in the bag")
    return 0

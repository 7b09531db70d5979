"""A PyTorch-style (map-style) dataset over an `undersea batch` folder.

No torch needed: the class has __len__ and __getitem__, which is all that
torch.utils.data.DataLoader asks of a dataset; wrap the arrays with
torch.from_numpy in a transform if you train with torch.

    ds = UnderseaDataset("dataset/")            # every shard's manifest
    sample = ds[0]                              # dict of numpy arrays and metadata
    sample["xyz"].shape, sample["params"], sample["aov"]["depth"].shape
"""

import json
import pathlib

import numpy as np


class UnderseaDataset:
    def __init__(self, folder, transform=None):
        self.folder = pathlib.Path(folder)
        self.transform = transform
        self.items = []
        for manifest in sorted(self.folder.glob("manifest*.jsonl")):
            for line in manifest.read_text().splitlines():
                if line.strip():
                    self.items.append(json.loads(line))
        self.items.sort(key=lambda item: item["index"])
        if not self.items:
            raise ValueError(f"{self.folder}: no manifest lines (not an undersea batch folder?)")

    def __len__(self):
        return len(self.items)

    def __getitem__(self, i):
        item = self.items[i]
        sample = {
            "id": item["id"],
            "params": item["params"],
            # Linear CIE XYZ, float32 [H, W, 3] (W/(m^2 sr)), as Frame.xyz.
            "xyz": np.load(self.folder / item["xyz"]),
            "png": str(self.folder / item["png"]),
            "aov": {},
            "camera": None,
        }
        if item.get("aov_dir"):
            d = self.folder / item["aov_dir"]
            sample["camera"] = json.loads((d / "camera.json").read_text())
            for channel in sample["camera"]["channels"]:
                sample["aov"][channel["name"]] = np.load(d / channel["file"])
        return self.transform(sample) if self.transform else sample


if __name__ == "__main__":
    import sys

    ds = UnderseaDataset(sys.argv[1] if len(sys.argv) > 1 else "dataset")
    s = ds[0]
    print(f"{len(ds)} items; {s['id']}: xyz {s['xyz'].shape}, params {s['params']}, channels {sorted(s['aov'])}")

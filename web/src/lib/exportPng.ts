// Export the image with its ray-tree overlay as one PNG (for slides): the rendered pixels scaled up
// (nearest neighbour) to the overlay's resolution, with the overlay drawn on top.

/** A new canvas: `image` scaled to `overlay`'s size, then `overlay` over it. */
export function compositeCanvas(image: HTMLCanvasElement, overlay: HTMLCanvasElement): HTMLCanvasElement {
  const w = Math.max(image.width, overlay.width);
  const h = Math.max(image.height, Math.round((w * image.height) / Math.max(1, image.width)));
  const out = document.createElement("canvas");
  out.width = w;
  out.height = h;
  const g = out.getContext("2d");
  if (!g) throw new Error("no 2D context");
  g.imageSmoothingEnabled = false;
  g.drawImage(image, 0, 0, w, h);
  g.imageSmoothingEnabled = true;
  g.drawImage(overlay, 0, 0, w, h);
  return out;
}

export function exportFileName(
  lesson: string | null,
  pixel: [number, number] | null,
  step: number | null,
): string {
  const parts = ["raytree", lesson ?? "scene"];
  if (pixel) parts.push(`px${pixel[0]}-${pixel[1]}`);
  if (step !== null) parts.push(`step${step}`);
  return `${parts.join("_").replace(/[^A-Za-z0-9_.-]/g, "")}.png`;
}

/** Downloads the composite as a PNG file. */
export async function downloadPng(canvas: HTMLCanvasElement, name: string): Promise<void> {
  const blob = await new Promise<Blob | null>((res) => canvas.toBlob(res, "image/png"));
  if (!blob) throw new Error("the canvas could not be encoded as PNG");
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  window.setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

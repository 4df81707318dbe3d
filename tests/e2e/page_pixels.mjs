// Pixel comparisons the browser tests share: a page's image against a PNG file written by the CLI.
import { readFileSync } from 'node:fs';

// Counts the pixels where a pane's last PNG (plane '3d': the 3D view's last still frame) and a
// file's PNG differ (decoded without colour management), or -1 when their sizes differ.
export function differingPixels(page, plane, file) {
  return page.evaluate(async ({ plane, b64 }) => {
    const decode = async (blob) => {
      const bmp = await createImageBitmap(blob, { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
      const c = new OffscreenCanvas(bmp.width, bmp.height), g = c.getContext('2d');
      g.drawImage(bmp, 0, 0);
      return g.getImageData(0, 0, bmp.width, bmp.height);
    };
    const a = plane === '3d' ? await decode(window.dasray.still.blob) : await window.dasray.panes[plane].pixels();
    const b = await decode(await (await fetch(`data:image/png;base64,${b64}`)).blob());
    if (a.width !== b.width || a.height !== b.height) return -1;
    let n = 0;
    for (let i = 0; i < a.data.length; i += 4)
      if (a.data[i] !== b.data[i] || a.data[i + 1] !== b.data[i + 1] || a.data[i + 2] !== b.data[i + 2]) n += 1;
    return n;
  }, { plane, b64: readFileSync(file).toString('base64') });
}


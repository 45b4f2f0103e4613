/**
 * A bare canvas overlay for many points (belief particles): one <canvas> over the map, redrawn after each
 * move/zoom, far cheaper than one Leaflet path per particle. Points are [lon, lat, weight] with a colour
 * and an opacity per cloud; weight scales each dot's alpha.
 */
import L from "leaflet";

export interface Cloud {
  points: [number, number, number][];
  color: string;
  opacity: number;
}

export class ParticleCanvas extends L.Layer {
  private canvas: HTMLCanvasElement | null = null;
  private clouds: Cloud[] = [];
  private ll: (lat: number, lon: number) => L.LatLngTuple = (lat, lon) => [lat, lon];
  private readonly redrawBound = () => this.redraw();

  /** `ll` places a WGS84 position on the map's plane (RenderContext.ll). */
  setClouds(clouds: Cloud[], ll: (lat: number, lon: number) => L.LatLngTuple): void {
    this.clouds = clouds;
    this.ll = ll;
    this.redraw();
  }

  onAdd(map: L.Map): this {
    const c = L.DomUtil.create("canvas", "particle-canvas leaflet-zoom-hide") as HTMLCanvasElement;
    c.setAttribute("data-testid", "particle-canvas");
    this.canvas = c;
    map.getPanes().overlayPane.appendChild(c);
    map.on("moveend zoomend resize viewreset", this.redrawBound);
    this.redraw();
    return this;
  }

  onRemove(map: L.Map): this {
    map.off("moveend zoomend resize viewreset", this.redrawBound);
    this.canvas?.remove();
    this.canvas = null;
    return this;
  }

  private redraw(): void {
    const map = this._map as L.Map | undefined;
    const c = this.canvas;
    if (!map || !c) return;
    const size = map.getSize();
    const dpr = window.devicePixelRatio || 1;
    c.width = Math.round(size.x * dpr);
    c.height = Math.round(size.y * dpr);
    c.style.width = `${size.x}px`;
    c.style.height = `${size.y}px`;
    L.DomUtil.setPosition(c, map.containerPointToLayerPoint([0, 0]));
    const g = c.getContext("2d");
    if (!g) return;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, size.x, size.y);
    for (const cloud of this.clouds) {
      const wMax = cloud.points.reduce((m, p) => Math.max(m, p[2]), 0) || 1;
      g.fillStyle = cloud.color;
      for (const [lon, lat, w] of cloud.points) {
        const pt = map.latLngToContainerPoint(this.ll(lat, lon));
        if (pt.x < -4 || pt.y < -4 || pt.x > size.x + 4 || pt.y > size.y + 4) continue;
        g.globalAlpha = cloud.opacity * (0.25 + 0.75 * (w / wMax));
        g.fillRect(pt.x - 1.5, pt.y - 1.5, 3, 3);
      }
    }
    g.globalAlpha = 1;
  }
}

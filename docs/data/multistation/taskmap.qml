<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>
<qgis version="3.22" styleCategories="Symbology">
  <pipe>
    <rasterrenderer type="paletted" band="1" opacity="1" alphaBand="-1">
      <colorPalette>
        <paletteEntry value="0" color="#ffffff" alpha="0" label="non-task"/>
        <paletteEntry value="1" color="#2171b5" alpha="255" label="priority I"/>
        <paletteEntry value="2" color="#74a6d2" alpha="255" label="priority II"/>
        <paletteEntry value="3" color="#c6dbef" alpha="255" label="priority III"/>
        <paletteEntry value="250" color="#e31a1c" alpha="255" label="charging station"/>
        <paletteEntry value="251" color="#33a02c" alpha="255" label="start"/>
        <paletteEntry value="252" color="#1b7837" alpha="255" label="start on charging station"/>
        <paletteEntry value="255" color="#08306b" alpha="255" label="obstacle"/>
      </colorPalette>
    </rasterrenderer>
  </pipe>
</qgis>
